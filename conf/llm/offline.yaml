# The embedded reward designer (no network, no key): seeded, a stand-in for an LLM
provider: offline
model: offline
# how far a revision moves from the best reward, in [0, 1]: 0 re-tunes a constant or two,
# 0.3 moves as GPT-4o's revisions do (calibrated), 1 rewrites the reward from the term library
drift: 0.3
