system { dims 1 order 2 input box [-1, 1] period nan }
workspace box [-10, 10]
init [0]
