"""The policies shipped with quadcurr: ``load_policy()`` (or ``load_policy("crazyflie")``)
returns the real-Crazyflie one (``cf21``), ``load_policy("paper")`` the paper's reproduction
(``cf2x``); README.md here says what each is."""
