system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region r = box [0, 1] x [2, 3]
region s = box [0, 1]^2
obstacle t = box [-1.5e0, .5]^1 x [-2, +2]
init [5, 5]
spec G F r & G F s & G !t
