"""Shared test settings: the course's networks are tiny, so torch runs them on one thread (faster
than several, and unaffected by other work on the machine)."""

import torch

torch.set_num_threads(1)
