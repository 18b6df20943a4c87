system { dims 1 order 1 input box [-1, 1] period -0.5 }
workspace box [-10, 10]
init [0]
