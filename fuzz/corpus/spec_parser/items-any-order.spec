spec F a
init [5, 5]
region a = box [0, 1]^2
workspace box [-10, 10]^2
system { dims 2 order 1 input box [-1, 1]^2 }
