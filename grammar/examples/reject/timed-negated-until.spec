# The benchmark's timed-reach form beside an untimed task.
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region home = box [-1, 1]^2
region goal = box [4, 6]^2
region door = box [2, 3] x [-1, 1]
init [0, 0]
spec !(home U[0, 5] goal)
