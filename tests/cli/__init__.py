"""The command line's tests, a file per command module of ``antpath.cli`` (``test_plan*.py``
for ``plan``, ``test_maps.py`` for convert/voxelize/scenes, ...); what every command shares
is in ``tests/contract``."""
