# The goal lies inside the union of two touching obstacles.
# expect: UNREALIZABLE
system { dims 2  order 1  input box [-1, 1]^2 }
workspace box [-10, 10]^2
region goal_0 = box [4, 6]^2
obstacle left = box [3, 5] x [3, 7]
obstacle right = box [5, 7] x [3, 7]
init [0, 0]
spec G F goal_0
