# Five goals to patrol, two of which (goal_0 and goal_4) overlap only in a
# sliver 0.37 wide. Visiting both in the sliver is one stop fewer, but the
# triple integrator must thread it; visiting each where it is wide lets the
# run sweep diagonally through all five. Synthesis runs both lassos and
# keeps the one that sees every goal sooner (from mc-small 040).
# expect: REALIZABLE
system { dims 2  order 3  input box [-1, 1]^2  period 0.0349595 }
workspace box [-10, 10]^2
region goal_0 = box [-6.10427, 7.20559] x [-2.99319, -1.07156]
region goal_1 = box [-9.5828, -9.2535] x [-7.41551, -3.0379]
region goal_2 = box [0.58247, 4.49265] x [3.72248, 8.53999]
region goal_3 = box [-7.60507, 6.89891] x [-8.84659, -4.28481]
region goal_4 = box [2.14667, 2.51478] x [-3.59838, 5.02064]
init [6.23962, 8.36877]
spec G F goal_0 & G F goal_1 & G F goal_2 & G F goal_3 & G F goal_4
