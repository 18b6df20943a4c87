# Two regions that touch at a face: staying in both forever is possible only
# on the shared face x = 2.
# expect: REALIZABLE
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region a = box [0, 2] x [0, 2]
region b = box [2, 4] x [0, 2]
init [-5, -5]
spec F G (a & b)
