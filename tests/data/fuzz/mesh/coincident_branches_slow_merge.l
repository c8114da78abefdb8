/* ABOP Fig. 1.24e: n=7, delta=25.7 */
angle increment: 25.7
lsystem: 1
derivation length: 7
axiom: X
X --> F[+X][-X]FX
F -->25.7
lsystem: 
