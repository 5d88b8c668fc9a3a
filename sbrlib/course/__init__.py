"""The course around the library: the registry of recipes and seeds, the shipped models, the
checks of the exercises, the student edition, notebook execution, sliders and the install
check. The top layer: nothing in sbrlib imports it except ``sbrlib``'s own names.
"""
