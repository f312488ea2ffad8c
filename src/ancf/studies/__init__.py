"""Studies: the paper's numerical examples, run and compared with the printed values."""
