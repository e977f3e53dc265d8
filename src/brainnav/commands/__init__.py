"""Sub-commands of ``brainnav`` that live beside their feature (see ``cli.COMMAND_MODULES``)."""
