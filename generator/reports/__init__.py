"""The writers of this repository's own reports and committed files: docs/validation.md
(``validate``), docs/verification.md (``verification``), docs/physiology.md (``physiology``),
docs/gallery.md (``gallery``), docs/benchmark.md (``benchmark``), docs/cohorts.md
(``cohort_report``), the committed netlists and stored periodic states (``committed``) and the
golden waveforms (``golden``). They run the studies and the simulation; nothing below imports them."""
