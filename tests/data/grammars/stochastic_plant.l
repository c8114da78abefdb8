/* ABOP Fig. 1.27 style stochastic bracketed plant: three successors for F, equal weights */
angle increment: 25.7
lsystem: 1
seed: 2024
derivation length: 5
axiom: F
F --> F[+F]F[-F]F : 0.33
F --> F[+F]F : 0.33
F --> F[-F]F : 0.34
endlsystem
