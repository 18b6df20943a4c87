workspace box [-10, 10]^2
init [0, 0]
