"""``python -m sbrlib.grade SUBMISSIONS --out grades.csv``: grade a class; ``python -m
sbrlib.grade --self NOTEBOOK``: preview one notebook's verdicts (see
:mod:`sbrlib.course.instructor.grading.grade`)."""

from sbrlib.course.instructor.grading.grade import main

if __name__ == "__main__":
    main()
