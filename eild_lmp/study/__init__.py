"""(curated exports below)"""
