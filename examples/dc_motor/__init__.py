"""A DC motor and a PI speed controller: two FMUs run together in fmikit's master."""
