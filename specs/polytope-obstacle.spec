# A slanted obstacle: the world of polygons is decided exactly on its slab
# decomposition, in rational arithmetic.
# expect: REALIZABLE
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region goal_0 = box [5, 7]^2
obstacle ramp = polytope { [1, 1] <= 4; [-1, 0] <= 0; [0, -1] <= 0 }
init [-5, -5]
spec G F goal_0
