* helper of include_bad_line.cir: a bad number on line 2
R9 in 0 2..2k
