"""Editor support: the TextMate grammar, the VS Code extension, the Vim syntax."""
