# A slanted slab across the whole workspace in space: the goal lies beyond
# it. The refutation is the bisection of Y into boxes, those inside the
# slab forming a closed wall between the start and the goal.
# expect: UNREALIZABLE
system { dims 3  order 1  input box [-1, 1]^3  period 0.05 }
workspace box [-10, 10]^3
region goal_0 = box [5, 7]^3
obstacle wall = polytope { [1, 0.5, 0.25] <= 3; [-1, -0.5, -0.25] <= -1; [0, 1, 0] <= 11; [0, -1, 0] <= 11; [0, 0, 1] <= 11; [0, 0, -1] <= 11 }
init [-5, -5, -5]
spec G F goal_0
