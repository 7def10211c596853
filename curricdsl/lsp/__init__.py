"""`curricc lsp`: the language server of .curric files, built on pygls (the `lsp` extra).

index: one text's diagnostics, symbols and name occurrences; words: what is offered and explained;
outline: the ten steps as document symbols; complete: completion items; server: the protocol.
"""
