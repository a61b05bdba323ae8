"""deck_env: six-DOF deck-motion records and the DeckLanding Gymnasium environment."""
