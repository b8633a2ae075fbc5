"""Exit codes of the ``stagesep`` commands: the one place they are defined."""

EXIT_OK = 0               # done; every requirement met (``stagesep check``)
EXIT_FAILED = 1           # no result: internal error, untrusted result, output not written
EXIT_INPUT = 2            # bad input (the message names the parameter, value and range)
EXIT_BINDING = 3          # the separation binds: friction stopped the sliding
EXIT_REQUIREMENT = 4      # ``stagesep check``: a requirement is not met (or not shown met)
EXIT_INTERRUPTED = 130    # Ctrl-C (128 + SIGINT, as a shell reports it)
# 143 / 129: SIGTERM / SIGHUP (128 + the signal), handled like Ctrl-C: stagesep_core.signals
