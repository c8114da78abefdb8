/* ABOP Fig. 1.24b: n=5, delta=20 */
angle increment: 20
lsystem: 1
derivation length: 5
axiom: F
F --> F[+F]F[-F][F]
endlsystem
