* first half of an include loop (helper of include_mutual_loop.cir)
.include include_loop_b.inc
R9 in 0 1k
