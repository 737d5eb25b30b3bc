"""The ``ilc`` command line: one module per command, the parser assembly, exit codes.

* :mod:`ilc.cli.main`: ``build_parser`` (every command module, in order) and ``main`` (errors
  to exit codes: bad input 2, interrupted 130, a closed pipe quietly 0);
* :mod:`ilc.cli.commands`: the command registry; each module holds one subcommand's parser
  and handler (``NAME``, ``SUMMARY``, ``ORDER``, ``add_arguments``, ``run``);
* :mod:`ilc.cli.argtypes` (argument types, the one-line-error parser, help layout),
  :mod:`ilc.cli.options` (option groups several commands share, the law flags from the law
  registry), :mod:`ilc.cli.output` (figures, the ``--animate`` GIF and closing lines);
* the jobs and plans commands call, one topic each: :mod:`ilc.cli.linear_ilc` (``analyse``,
  ``learn``), :mod:`ilc.cli.walkers` (a walker by name, its parameters and initial state),
  :mod:`ilc.cli.passive_walks` (``walk``, ``fixed-point``), :mod:`ilc.cli.walk_learn_spec`
  (``walk-learn``'s options and spec) and :mod:`ilc.cli.sweep_plans` (``sweep``).

A new command is one module in :mod:`ilc.cli.commands`; a new law is one class in
:mod:`ilc.learn.laws` (its flags and help follow from :mod:`ilc.learn.law_registry`).
"""
