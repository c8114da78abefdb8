/* ABOP Fig. 1.24f: n=5, delta=22.5 */
angle increment: 22.5
lsystem: 1
derivation length: 5
axiom: X
X --> F-[[X]+X]+F[+FX]-X
F --> FF
endlsystem
