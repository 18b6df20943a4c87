# A slanted obstacle in three dimensions, decided on the adaptive
# refinement: the witness is a polyline read exactly against the ramp.
# expect: REALIZABLE
system { dims 3  order 1  input box [-1, 1]^3  period 0.05 }
workspace box [-10, 10]^3
region goal_0 = box [5, 7]^3
obstacle ramp = polytope { [1, 1, 1] <= 4; [-1, 0, 0] <= 0; [0, -1, 0] <= 0; [0, 0, -1] <= 0 }
init [-5, -5, -5]
spec G F goal_0
