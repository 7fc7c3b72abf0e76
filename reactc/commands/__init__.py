"""The commands of `reactc`, one module each, each with `main(args) -> int` (the exit
code). cli.py parses the command line and imports only the module of the command that
runs, so that a command pays at start-up for what it uses and no more."""
