"""Construction action suite: the paper's action catalogue as human motions."""
