"""predictor: deck-motion predictors (numpy and scipy only)."""
