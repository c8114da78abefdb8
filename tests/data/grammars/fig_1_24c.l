/* ABOP Fig. 1.24c: n=4, delta=22.5 */
angle increment: 22.5
lsystem: 1
derivation length: 4
axiom: F
F --> FF-[-F+F+F]+[+F-F-F]
endlsystem
