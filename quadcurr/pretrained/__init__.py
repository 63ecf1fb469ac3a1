"""The policies shipped with quadcurr: ``load_policy()`` returns the paper's (``cf2x``),
``load_policy("crazyflie")`` the real-Crazyflie one (README.md here says what each is)."""
