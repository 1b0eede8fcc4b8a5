"""The Lark grammars shipped inside the package (this folder is ``ltlsynth.grammars``)."""
