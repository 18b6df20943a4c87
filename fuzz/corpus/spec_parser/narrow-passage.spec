# A wall across the workspace with one passage 0.001 wide.
# expect: REALIZABLE
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region near = box [-9, -8] x [-1, 1]
region far = box [8, 9] x [-1, 1]
obstacle wall_low = box [0, 0.5] x [-10, 2]
obstacle wall_high = box [0, 0.5] x [2.001, 10]
init [-5, 0]
spec G F near & G F far
