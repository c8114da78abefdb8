/* ABOP section 1.8: a signal propagating through a filament (context-sensitive) */
lsystem: 1
derivation length: 3
axiom: baaaaaaaa
b < a --> b
b --> a
endlsystem
