system { dims 2 order 2 speed 3 input box [-1, 1]^2 }
workspace box [-10, 10]^2
init [0, 0]
