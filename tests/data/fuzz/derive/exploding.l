derivation length: 40
axiom: A
A --> AAAAAAAA[A]
endlsystem
