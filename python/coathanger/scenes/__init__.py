"""Scene scripts (one per figure or table), installed as coathanger.scenes."""
