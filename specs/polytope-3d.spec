# A slanted obstacle in three dimensions: polygon worlds are decided exactly
# in the plane only, so chainsynth answers only what it can prove here.
# expect: UNKNOWN
system { dims 3  order 1  input box [-1, 1]^3  period 0.05 }
workspace box [-10, 10]^3
region goal_0 = box [5, 7]^3
obstacle ramp = polytope { [1, 1, 1] <= 4; [-1, 0, 0] <= 0; [0, -1, 0] <= 0; [0, 0, -1] <= 0 }
init [-5, -5, -5]
spec G F goal_0
