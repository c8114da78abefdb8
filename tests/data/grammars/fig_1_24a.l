/* ABOP Fig. 1.24a: bracketed OL-system, n=5, delta=25.7 */
angle increment: 25.7
lsystem: 1
derivation length: 5
axiom: F
F --> F[+F]F[-F]F
endlsystem
