system { dims 0 order 2 input box [-1, 1] }
workspace box [-10, 10]
init [0]
