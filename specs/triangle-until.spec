# Triangles and a slanted goal partly under a rock: reach `dock` without
# entering `lawn` first, then stay out of `lawn` for good. Decided on the
# exact polygon decomposition; the lasso's word is checked, not only its visits.
# expect: REALIZABLE
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region lawn = polytope { [0, -1] <= 2; [1, 1] <= 6; [-1, 1] <= 6 }
region dock = polytope { [1, -1] <= 2; [-1, 1] <= 0; [1, 1] <= -4; [-1, -1] <= 6 }
obstacle rock = polytope { [-1, 0] <= 3; [0, -1] <= 6; [1, 1] <= -5 }
obstacle spike = polytope { [0, -1] <= 10; [4, 1] <= 26; [-4, 1] <= -14 }
init [-8, -8]
spec !lawn U dock & F G !lawn
