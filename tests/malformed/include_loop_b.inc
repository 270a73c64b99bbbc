* second half of an include loop (helper of include_mutual_loop.cir)
.include include_loop_a.inc
