"""The policy shipped with quadcurr: ``load_policy()`` with no argument returns it."""
