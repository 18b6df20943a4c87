# The goal is in free space but enclosed by four walls.
# expect: UNREALIZABLE
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region goal_0 = box [5, 6]^2
obstacle north = box [3, 8] x [8, 8.5]
obstacle south = box [3, 8] x [3, 3.5]
obstacle west = box [3, 3.5] x [3, 8.5]
obstacle east = box [7.5, 8] x [3, 8.5]
init [0, 0]
spec G F goal_0
