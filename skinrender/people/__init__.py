"""People: ``--model human``, MakeHuman's body shaped by Anny's phenotypes and rigged with
MakeHuman's standard rigs, built by skinrender's own numpy code from the CC0 data in the
pinned ``anny`` wheel (see docs/people.md). Nothing here imports torch or Anny's code."""
