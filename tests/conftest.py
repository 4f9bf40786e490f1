"""Test-suite root. Its folder is put on ``sys.path`` by pytest, so that helper modules shared
by several test folders (such as :mod:`map_setup`) import by their plain names."""
