"""The `fma` command-line tool: one module per subcommand."""
