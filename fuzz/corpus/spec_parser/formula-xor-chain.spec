system { dims 2  order 2  input box [-1, 1]^2  period 0.05 }
workspace box [-10, 10]^2
region p0 = box [0, 1]^2
region p1 = box [1, 2]^2
region p2 = box [2, 3]^2
region p3 = box [3, 4]^2
region p4 = box [4, 5]^2
region p5 = box [5, 6]^2
region p6 = box [6, 7]^2
region p7 = box [7, 8]^2
region p8 = box [8, 9]^2
region p9 = box [0, 1]^2
region p10 = box [1, 2]^2
region p11 = box [2, 3]^2
region p12 = box [3, 4]^2
region p13 = box [4, 5]^2
region p14 = box [5, 6]^2
region p15 = box [6, 7]^2
region p16 = box [7, 8]^2
region p17 = box [8, 9]^2
region p18 = box [0, 1]^2
region p19 = box [1, 2]^2
init [0, 0]
spec p0 ^ p1 ^ p2 ^ p3 ^ p4 ^ p5 ^ p6 ^ p7 ^ p8 ^ p9 ^ p10 ^ p11 ^ p12 ^ p13 ^ p14 ^ p15 ^ p16 ^ p17 ^ p18 ^ p19
