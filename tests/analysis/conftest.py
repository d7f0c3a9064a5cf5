import os
import sys

# make tests/analysis/sweep_funcs.py importable here and in spawned worker processes
sys.path.insert(0, os.path.dirname(__file__))
