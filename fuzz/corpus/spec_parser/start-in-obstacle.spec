# The start lies inside an obstacle: unrealizable whatever the task.
# expect: UNREALIZABLE
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region goal_0 = box [4, 6]^2
obstacle crate = box [-1, 1]^2
init [0.5, 0]
spec G F goal_0
