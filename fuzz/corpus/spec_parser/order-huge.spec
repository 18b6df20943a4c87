system { dims 1 order 5000 input box [-1, 1] }
workspace box [-10, 10]
init [0]
