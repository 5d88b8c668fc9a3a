"""Progress bars that end finished when their loop stops early."""

from sbrlib.core.progress import finish_early


def test_finish_early_ends_a_notebook_bar_green_and_full():
    from tqdm.notebook import tqdm

    bar = tqdm(total=10, desc="training", display=False)
    bar.update(7)
    finish_early(bar)
    progress = bar.container.children[1]
    assert (progress.value, progress.max, progress.bar_style) == (7, 7, "success")


def test_a_notebook_bar_closed_early_turns_red():
    """What finish_early avoids: tqdm marks n < total as a failure."""
    from tqdm.notebook import tqdm

    bar = tqdm(total=10, display=False)
    bar.update(7)
    bar.close()
    assert bar.container.children[1].bar_style == "danger"


def test_finish_early_works_on_a_console_bar(capsys):
    from tqdm import tqdm

    bar = tqdm(total=10)
    bar.update(3)
    finish_early(bar)
    assert bar.total == 3 and "3/3" in capsys.readouterr().err
