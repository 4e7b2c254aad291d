"""The ``meshkit`` command-line front end (package ``meshkit_cli``); it calls the public API
only."""
