"""``python -m sbrlib.grade SUBMISSIONS --out grades.csv``: grade a class (see
:mod:`sbrlib.course.grading`)."""

from sbrlib.course.grading import main

if __name__ == "__main__":
    main()
