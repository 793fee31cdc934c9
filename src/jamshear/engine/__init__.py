"""The simulation engine: contact law, neighbour list, SLLOD kernel, protocols, files.

Imports nothing from the pipeline, analysis, figures or report layers.
"""
