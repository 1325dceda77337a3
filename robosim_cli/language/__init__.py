"""Stage 1 of the pipeline: the frame language.

reader (text -> nodes with positions) -> objects (includes, inheritance) ->
evaluator with functions (AutoLISP built-ins) and commands (AutoCAD drawing
commands, `mesh`) over values; program.load chains them. describe answers
`robosim show`. The prelude (prelude.lsp) is written in the language.
"""
