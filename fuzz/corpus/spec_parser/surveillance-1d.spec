# The benchmark's surveillance task on a line: visit both goals forever.
# expect: REALIZABLE
system { dims 1  order 2  input box [-1, 1]  period 0.05 }
workspace box [-10, 10]
region goal_0 = box [-8, -6]
region goal_1 = box [5, 7]
obstacle obstacle_0 = box [8, 9]
init [-9]
spec G !obstacle_0 & G F goal_0 & G F goal_1
