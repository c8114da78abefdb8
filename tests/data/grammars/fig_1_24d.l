/* ABOP Fig. 1.24d: n=7, delta=20 */
angle increment: 20
lsystem: 1
derivation length: 7
axiom: X
X --> F[+X]F[-X]+X
F --> FF
endlsystem
