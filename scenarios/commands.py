"""Sub-commands that live in their own modules: each entry registers a parser."""


def _tow_test(sub):
    from scenarios import tow_test
    tow_test.add_parser(sub)


REGISTRY = [_tow_test]
