system { dims 1 order 2 input box [-1, 1] }
workspace [-10, 10]
init [0]
