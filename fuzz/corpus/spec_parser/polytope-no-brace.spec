system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
obstacle o = polytope [1, 0] <= 1
init [0, 0]
