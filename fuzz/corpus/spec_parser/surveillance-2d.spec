# The benchmark's surveillance task in the plane: a double integrator visits
# three goals forever and never touches the two obstacles.
# expect: REALIZABLE
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region goal_0 = box [4, 6] x [4, 6]
region goal_1 = box [-7, -5] x [3, 5]
region goal_2 = box [-2, 0] x [-8, -6]
obstacle wall = box [1, 2] x [-10, 3]
obstacle block = box [-4, -2] x [0, 2]
init [0, 0]
spec G !(wall | block) & G F goal_0 & G F goal_1 & G F goal_2
