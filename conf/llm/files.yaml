# Replies read from files, no model, no tokens: the *.md files of llm.path are replies used
# verbatim, its *.py files reward code (sent in a fenced python block), in name order, K per
# request, cycling. For hand-written or published rewards, and for fault-injection tests.
provider: files
model: files
# the directory (required): llm=files llm.path=DIR
path: ""
