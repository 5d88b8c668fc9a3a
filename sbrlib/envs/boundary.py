"""What every sbrlib env refuses at ``reset``, before it changes anything: a seed that is not None
or an integer >= 0, and reset options it does not know.
"""

from __future__ import annotations

from sbrlib.core.validation import require_seed


def checked_reset(seed, options, known: tuple[str, ...]) -> tuple[int | None, dict]:
    """The reset's seed as a Python int (or None) and its ``options`` as a dict, once both are
    checked (gymnasium itself takes no numpy integer as a seed).

    Raises:
        ValueError: a bad seed, or options that are not a dict or name an option not in
            ``known``.
    """
    seed = require_seed("seed", seed)
    if options is None:
        options = {}
    if not isinstance(options, dict):
        raise ValueError(f"options must be a dict or None, got {options!r}")
    unknown = sorted(map(str, set(options) - set(known)))
    if unknown:
        raise ValueError(f"unknown reset options {unknown}; this env takes "
                         f"{', '.join(known) if known else 'none'}")
    return seed, options
