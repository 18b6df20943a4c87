system { period 0.01 order 3 dims 2 input polytope { [1, 0] <= 1; [-1, 0] <= 1; [0, 1] <= 1; [0, -1] <= 1 } }
workspace box [-10, 10]^2
init [1, 2]
