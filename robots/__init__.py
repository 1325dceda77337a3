"""Example frame programs, shipped so that `robosim demo` finds the paper robot."""
