"""One module per ``quadcurr`` subcommand, each a thin ``@hydra.main`` over a plain function."""
