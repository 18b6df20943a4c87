# Surveillance in 3-D with a triple integrator.
# expect: REALIZABLE
system { dims 3  order 3  input box [-1, 1]^3  period 0.02 }
workspace box [-10, 10]^3
region goal_0 = box [5, 7] x [5, 7] x [5, 7]
region goal_1 = box [-7, -5] x [-2, 2] x [3, 4]
obstacle slab = box [0, 1] x [-10, 10] x [-10, 8]
init [-1, 0, 0]
spec G !slab & G F goal_0 & G F goal_1
