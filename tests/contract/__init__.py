"""The command-line contract (docs/contract.md) across commands, a file per promise:
messages and options, output targets, signals and pipes, and fuzzed inputs and flags."""
