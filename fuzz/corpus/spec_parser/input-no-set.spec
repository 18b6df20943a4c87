system { dims 1 order 2 input period 0.05 }
workspace box [-10, 10]
init [0]
