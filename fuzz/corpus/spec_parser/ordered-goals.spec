# Goals in a fixed order: g1 before g2 before g3.
# expect: REALIZABLE
system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region g1 = box [-8, -6] x [-8, -6]
region g2 = box [6, 8] x [-8, -6]
region g3 = box [6, 8] x [6, 8]
init [0, 0]
spec (!g2 U g1) & (!g3 U g2) & F g3
