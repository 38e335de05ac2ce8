"""The club's own data: the squad database (players, sessions, solved kicks)."""

ENV_VAR = "FREEKICK_DATA"  # a path to the squad database, like --data (tests use it)
