"""The output layer: what an analysis writes (tables, summary, spectra) and
the staged folders it writes into. Import from the modules (``.tables``,
``.sink``, ``.spectra``, ``.streamstats``); this file imports nothing.
"""
