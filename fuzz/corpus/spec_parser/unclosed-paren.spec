system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region a = box [0, 1]^2
init [0, 0]
spec G (a | F a
